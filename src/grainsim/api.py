"""Running a config: scene, time step, chunks of steps, observers, result files.

Checkpoints are written and verified by :mod:`grainsim.checkpoint`, results
directories made, locked and kept apart by :mod:`grainsim.outdir`.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import attrs
import numpy as np

from grainsim import __version__, checkpoint
from grainsim.checkpoint import CHECKPOINT, CRASH, OLD_CHECKPOINTS
from grainsim.errors import ResumeError, UsageError
from grainsim.io import atomic_output, atomic_write_text, write_json
from grainsim.jit import source_fingerprint
from grainsim.observers import RunContext
from grainsim.outdir import RESOLVED, claim, ensure_directory, locked
from grainsim.progress import RunProgress
from grainsim.registry import registry
from grainsim.kernel import warmup
from grainsim.scenes import SCENES, scene_dimensions, scene_models
from grainsim.simulation import Simulation, SimulationError, threads_for
from grainsim.timestep import TIME_UNIT, choose_time_step, max_steps, steps_to_max_time, time_unit


@attrs.define(eq=False)
class Result:
    """What a run produced: ``summary`` (the mapping written to summary.json),
    the final ``simulation`` (state, ledger), the ``config`` and the ``out`` directory."""

    summary: dict
    simulation: Simulation
    config: object
    out: Path | None


def prepare(config, profile: bool = False, threads: int = 1) -> tuple[Simulation, dict]:
    """The simulation a config describes, and the time-step facts for the summary
    (``profile``: a kernel with phase clocks, see grainsim.kernel.clock; ``threads``: see
    :class:`grainsim.simulation.Simulation`)."""
    models, touch, _ = scene_models(config)
    if scene_dimensions(config) == 2:
        # With empty caches, part of the kernel compiles on the other core while the grains are built
        # (the 3D kernel has no warm-up yet).
        warmup.start(models, touch, config.material, config.grains.radius)
    scene = SCENES[config.scene].build(config)
    radius = config.grains.radius
    scene.check_overlaps(config.run.max_overlap * radius)
    dt, dt_spring, period = time_step(config, scene.models)
    sim = Simulation(scene, dt, config.run.skin * radius, profile, threads=threads)
    return sim, {"dt_s": dt, "dt_spring": dt_spring, "dt_spring_period_s": period}


def time_step(config, models) -> tuple[float, str, float | None]:
    """(dt, the spring that set it, its period) of a config whose scene has ``models``: ``run.dt``
    if given, else ``run.dt_factor`` times the shortest spring period (grainsim.timestep)."""
    if config.run.dt is not None:
        return config.run.dt, "explicit (run.dt)", None
    mass = config.material.grain_mass(config.grains.radius)
    return choose_time_step(models, config.material, config.grains.radius, mass,
                            config.grains.moment_of_inertia(mass), config.run.dt_factor)


class PhaseClock:
    """Wall seconds spent per phase of a run (the summary's ``wall_seconds_by_phase``)."""

    def __init__(self):
        self.seconds: dict[str, float] = {}

    def add(self, phase: str, since: float) -> float:
        """Book the time since ``since`` (a perf_counter value) to ``phase``; returns now."""
        now = time.perf_counter()
        self.seconds[phase] = self.seconds.get(phase, 0.0) + now - since
        return now


class Run:
    """One run of a config: the loop over chunks, observers, checkpoints and guards."""

    def __init__(self, config, out: Path | None, auto_threads: int | None = None):
        self.wall0 = time.perf_counter()
        self.cpu0 = time.process_time()
        self.clock = PhaseClock()
        self.config = config
        self.out = out
        self.sim, self.dt_facts = prepare(config, threads=threads_for(config.run.threads, auto_threads))
        self.unit = time_unit(config.material, config.grains.radius)
        self.context = RunContext(
            config=config, out=out, time_unit=self.unit, initial_kinetic=self.sim.ledger.initial_kinetic
        )
        reg = registry()
        self.observers = [reg.get("observer", n).factory(p, self.context) for n, p in config.observers.items()]
        for obs in self.observers:
            obs.start(self.sim, self.context)
        self.total = max_steps(config, self.sim.dt, self.unit)
        # A run that run.max_steps ends before max_time must not read as one that got there.
        self.stopped_by = "max_time" if self.total == steps_to_max_time(config, self.sim.dt, self.unit) else "max_steps"
        self.wall_before = 0.0  # wall time of the run's earlier lives (resumed runs)
        self.cpu_before = 0.0  # their CPU time; None when a life before did not count it
        self.resumed_from_tn = None
        self.fingerprints = with_this_code([])  # the code of each of the run's lives
        self.startup = time.perf_counter() - self.wall0
        self.energy_scale = self._energy_scale()

    def _energy_scale(self) -> float:
        books = self.sim.books()
        return books["kinetic_translational"] + books["kinetic_rotational"] + sum(books["elastic"].values())

    def loop(self, progress: bool, checkpoint_steps: int | None) -> None:
        """Advance chunk by chunk to the end (max time, or an observer's stop)."""
        sim, config = self.sim, self.config
        next_checkpoint = None
        if checkpoint_steps:
            next_checkpoint = (sim.state.steps // checkpoint_steps + 1) * checkpoint_steps
        with RunProgress(enabled=progress, total_steps=self.total, dt=sim.dt, unit=self.unit) as bar:
            while sim.state.steps < self.total:
                step = sim.state.steps
                ends = [config.run.chunk_steps + step, self.total]
                ends += [d for d in (o.next_due(step) for o in self.observers) if d is not None and d > step]
                if next_checkpoint:
                    ends.append(next_checkpoint)
                t = time.perf_counter()
                try:
                    sim.advance(min(ends) - step)
                except SimulationError as exc:
                    self._save_crash(exc)
                    raise
                t = self.clock.add("steps", t)
                bar.update(sim.state.steps)
                for obs in self.observers:
                    if obs.next_due(step) == sim.state.steps:
                        obs.observe(sim, self.context)
                        t = self.clock.add(f"observer {obs.name}", t)
                self._guard_energy()
                t = self.clock.add("energy guard", t)
                if next_checkpoint and sim.state.steps >= next_checkpoint:
                    self.write_checkpoint(CHECKPOINT, sim.snapshot(copy=False))
                    next_checkpoint += checkpoint_steps
                    t = self.clock.add("checkpoints", t)
                stop = next((o for o in self.observers if o.should_stop(sim, self.context)), None)
                if stop is not None:
                    self.stopped_by = stop.name
                    break

    def _guard_energy(self) -> None:
        """Stop a run whose kinetic energy grows past what could have entered it."""
        guard = self.config.run.energy_guard
        s = self.sim.state
        kinetic = 0.5 * float(np.sum(s.mass[:, None] * s.vel**2) + np.sum(s.inertia * s.spin_squares()))
        formed = -self.sim.ledger.channels().get("contact_formation", 0.0)
        # The floor (1e-25 J per grain, a 0.1 um grain at 0.2 mm/s) keeps rounding
        # noise in a scene at rest from counting as runaway.
        entered = max(self.energy_scale + max(formed, 0.0), 1e-25 * s.n_grains)
        if kinetic > guard * entered:
            fastest = int(np.argmax(s.mass * np.sum(s.vel**2, axis=1) + s.inertia * s.spin_squares()))
            exc = SimulationError(
                f"runaway energy at step {s.steps}, fastest {self.sim.describe_grain(fastest)}: "
                f"kinetic energy {kinetic:.3e} J exceeds {guard:g} times what "
                f"entered the scene ({entered:.3e} J); the time step "
                f"{self.sim.dt:.3g} s is probably too large",
                self.sim.snapshot(),
            )
            self._save_crash(exc)
            raise exc

    def _save_crash(self, exc: SimulationError) -> None:
        if self.out is not None and exc.snapshot is not None:
            self.write_checkpoint(CRASH, exc.snapshot)
            exc.args = (f"{exc.args[0]}; last good state saved to {self.out / CRASH} (replay: grainsim run --resume)",)

    def write_checkpoint(self, name: str, snapshot) -> None:
        """Everything needed to continue bit-identically (:mod:`grainsim.checkpoint`), written atomically."""
        if self.out is None:
            return
        state, values, extras = snapshot
        record = checkpoint.RunRecord(
            state=state,
            ledger=values,
            extras=extras,
            reference_energy=self.sim.ledger.reference_energy,
            initial_kinetic=self.sim.ledger.initial_kinetic,
            energy_scale=self.energy_scale,
            wall_seconds=self.wall_before + time.perf_counter() - self.wall0,
            cpu_seconds=self._cpu_seconds(),
            phase_seconds=self.clock.seconds,
            observers={name: obs.state() for name, obs in zip(self.config.observers, self.observers)},
            source_fingerprints=self.fingerprints,
        )
        checkpoint.write(self.out / name, record, self.config.digest())

    def restore(self, saved: checkpoint.Checkpoint) -> None:
        """Continue from a checkpoint written by :meth:`write_checkpoint` (read and verified by
        :func:`grainsim.checkpoint.read`)."""
        path = saved.path
        record = saved.record(self.sim)
        if set(record.observers) != set(self.config.observers):
            raise ResumeError(f"{path}: holds the observers {sorted(record.observers)}, the config names "
                              f"{sorted(self.config.observers)}")
        self.sim.restore_snapshot((record.state, record.ledger, record.extras))
        self.sim.ledger.reference_energy = record.reference_energy
        self.sim.ledger.initial_kinetic = record.initial_kinetic
        self.context.initial_kinetic = record.initial_kinetic
        for name, obs in zip(self.config.observers, self.observers):
            try:
                obs.restore(record.observers[name], self.sim, self.context)
            except (ValueError, TypeError, KeyError, IndexError, OSError) as exc:
                raise ResumeError(f"{path}: the state of observer {name!r} cannot be restored: {exc}") from None
        self.energy_scale = record.energy_scale
        self.wall_before = record.wall_seconds
        self.cpu_before = record.cpu_seconds
        self.clock.seconds = dict(record.phase_seconds)
        self.resumed_from_tn = self.sim.time / self.unit
        self.fingerprints = with_this_code(record.source_fingerprints)

    def _cpu_seconds(self) -> float | None:
        # A worker that shares its core with others takes longer than it computes: what a run
        # costs is its CPU time (all its threads), which its wall time only bounds.
        if self.cpu_before is None:
            return None
        return self.cpu_before + time.process_time() - self.cpu0

    def finish(self) -> Result:
        sim = self.sim
        t = time.perf_counter()
        summary = core_summary(self.config, sim, self.dt_facts, self.unit)
        t = self.clock.add("summary", t)
        for obs in self.observers:
            summary.update(obs.finish(sim, self.context))
            t = self.clock.add(f"observer {obs.name}", t)
        summary["stopped_by"] = self.stopped_by
        summary["startup_seconds"] = self.startup
        summary["resumed_from_tn"] = self.resumed_from_tn
        summary["source_fingerprints"] = self.fingerprints
        if self.out is not None:
            write_final_state(self.out / "final_state.npz", sim)
            t = self.clock.add("final state file", t)
        summary["wall_seconds_by_phase"] = {"startup": self.startup, **self.clock.seconds}
        summary["wall_seconds"] = self.wall_before + time.perf_counter() - self.wall0
        summary["cpu_seconds"] = self._cpu_seconds()
        if self.out is not None:
            write_json(self.out / "summary.json", summary)
        return Result(summary=summary, simulation=sim, config=self.config, out=self.out)


def with_this_code(fingerprints: list) -> list:
    """The code fingerprints of a run's earlier lives, then this process's code
    (:func:`grainsim.jit.source_fingerprint`) unless the last life ran it too."""
    now = source_fingerprint()
    return list(fingerprints) if fingerprints and fingerprints[-1] == now else [*fingerprints, now]


def run(config, out=None, progress: bool = False, checkpoint_every: float | None = None,
        overwrite: bool = False, auto_threads: int | None = None) -> Result:
    """Run ``config`` to its end; writes summary.json, final_state.npz and
    config.resolved.yaml into ``out``. ``checkpoint_every`` (T_n)
    writes ``out/checkpoint.npz`` that often, for :func:`resume`. ``out`` is
    locked while the run writes it, and may hold only this config's results
    unless ``overwrite`` (see :mod:`grainsim.outdir`). ``auto_threads``: the
    threads ``run.threads: auto`` means (default: every core; a sweep worker: 1).
    ``config``: a :class:`grainsim.config.Config`, or a YAML path or mapping, loaded and
    validated first."""
    from grainsim.config import Config, load_config

    if not isinstance(config, Config):
        config = load_config(config)
    _check_checkpoint_every(config, checkpoint_every)
    if out is None:
        if checkpoint_every is not None:
            raise UsageError("checkpoints need an output directory")
        job = Run(config, None, auto_threads)
        job.loop(progress, None)
        return job.finish()
    out = ensure_directory(Path(out))
    with locked(out):
        claim(out, config, overwrite)
        atomic_write_text(out / RESOLVED, config.to_yaml())
        job = Run(config, out, auto_threads)
        job.loop(progress, _checkpoint_steps(job, checkpoint_every))
        return job.finish()


def resume(out, progress: bool = False, checkpoint_every: float | None = None,
           auto_threads: int | None = None) -> Result:
    """Continue the run whose results directory is ``out`` from its last checkpoint
    (ResumeError when there is none it can verify, see :mod:`grainsim.checkpoint`);
    ``auto_threads`` as for :func:`run`."""
    from grainsim.config import load_config

    out = Path(out)
    if not out.is_dir():
        raise ResumeError(f"{out}: no such run directory; expected the results directory of a checkpointed run")
    path = next((out / name for name in (CHECKPOINT, CRASH) if (out / name).exists()), None)
    if path is None:
        old = [name for name in OLD_CHECKPOINTS if (out / name).exists()]
        if old:
            raise ResumeError(
                f"{out / old[0]}: a checkpoint of an older grainsim (a pickle, and before its format 3 in t_c, "
                f"not T_n); pickles are never loaded, since loading one can run code. Rerun the config "
                f"({out / RESOLVED})"
            )
        raise ResumeError(f"{out}: no {CHECKPOINT} (run with --checkpoint-every) or {CRASH} to resume from")
    with locked(out):
        config = load_config(out / RESOLVED)
        _check_checkpoint_every(config, checkpoint_every)
        saved = checkpoint.read(path, config.digest())  # before anything is built: a bad file is refused at once
        job = Run(config, out, auto_threads)
        job.restore(saved)
        job.loop(progress, _checkpoint_steps(job, checkpoint_every))
        return job.finish()


def _check_checkpoint_every(config, every: float | None) -> None:
    if every is not None and not (math.isfinite(every) and 0 < every <= config.run.max_time):
        raise UsageError(
            f"--checkpoint-every must be a time above 0 and at most run.max_time = {config.run.max_time:g}, got {every!r}"
        )


def _checkpoint_steps(job: Run, every: float | None) -> int | None:
    return None if every is None else max(1, round(every * job.unit / job.sim.dt))


def write_final_state(path: Path, sim: Simulation) -> None:
    """Grains and contacts at the end of the run (npz; SI units)."""
    s = sim.state
    names = np.array([m.name for m in sim.models])
    # 2D: the grains' angles; 3D: their orientation quaternions (w, x, y, z).
    turned = {"angles": s.phi} if sim.dimensions == 2 else {"orientations": s.rot}
    with atomic_output(path) as stream:
        np.savez_compressed(
            stream, positions=s.pos, velocities=s.vel, **turned, angular_velocities=s.omega, radii=s.radius,
            masses=s.mass, contacts=s.pairs(), contact_model=names[sim.contact_models()],
            contact_state=s.cstate[:, : s.n_contacts].T, contact_pointers=s.cptr[: s.n_contacts],
        )


def core_summary(config, sim: Simulation, dt_facts: dict, unit: float) -> dict:
    """The keys every run reports, observers or not."""
    books = sim.books()
    n = sim.state.n_grains
    return {
        "grainsim_version": __version__,
        "scene": config.scene,
        **({"dimensions": 3} if sim.dimensions == 3 else {}),  # 2D summaries as they were
        "seed": config.seed,
        "grains": n,
        "contact_models": [m.name for m in sim.models],
        "steps": sim.state.steps,
        **dt_facts,
        "time_unit_s": unit,
        "simulated_time_s": sim.time,
        "time_unit": TIME_UNIT,
        "simulated_time_tn": sim.time / unit,
        "contacts": sim.state.n_contacts,
        "contacts_by_model": {m.name: int(np.sum(sim.contact_models() == i)) for i, m in enumerate(sim.models)},
        "mean_contacts_per_grain": 2.0 * sim.state.n_contacts / n,
        "energy_balance_error": books["balance_error"],
        "events": books["counts"],
    }
