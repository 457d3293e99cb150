"""Checks of a loaded config across its sections, made before anything is built or compiled.

* each block's own cross-field check: a parameter class may define
  ``check_config(self, config)``, raising :class:`grainsim.validators.FieldError`
  (or ValueError) when a value does not fit the rest of the config (snapshot
  times after the end of the run, an aggregate file that is not there);
* the time step against the stiffest spring of the scene: at or above the
  stability limit T/pi of velocity Verlet it is refused unless
  ``run.allow_unstable_dt``;
* the number of steps the run can take, within 64-bit step counters;
* ``run.threads`` within the threads numba can run here;
* a 3D scene (``dimensions: 3``) names only contact models with a 3D law (and none of
  their choices that law lacks), observers that work in 3D and spherical grains;
* the memory the scene needs (:mod:`grainsim.memory`) against what the
  machine has: a scene too large is refused with the estimate.

The checks are unit-agnostic: times go through :func:`grainsim.timestep.time_unit`.
"""

from __future__ import annotations

import math

from grainsim.memory import too_large
from grainsim.validators import STABLE_DT_FACTOR, FieldError

MAX_STEPS = 2**53
"""Most steps a run may take (step counters are 64-bit; 2^53 steps is decades of computing)."""


def _blocks(config):
    """(key path, parameter object) of every block that may carry a check_config."""
    yield (config.scene,), config.scene_params
    for name, params in config.contacts.models.items():
        yield ("contacts", "models", name), params
    if config.sinter is not None:
        yield ("sinter",), config.sinter
    for name, params in config.observers.items():
        yield ("observers", name), params
    for k, (_, params) in enumerate(config.scene_resolved or ()):
        yield (config.scene, "aggregates", k), params


def _marked(marks, path: tuple, exc: ValueError):
    if isinstance(exc, FieldError):
        return marks.error(path + exc.path, str(exc))
    return marks.error(path, str(exc))


def check_config(config, marks) -> None:
    """Raise the ConfigError of the first check (module docstring) that ``config`` fails."""
    for path, params in _blocks(config):
        check = getattr(params, "check_config", None)
        if check is not None:
            try:
                check(config)
            except ValueError as exc:
                raise _marked(marks, path, exc) from None
    _check_dimensions(config, marks)
    _check_time_step(config, marks)
    _check_threads(config, marks)
    _check_memory(config, marks)


def _stiffest(config, marks) -> tuple[str, float]:
    from grainsim.scenes import scene_models
    from grainsim.timestep import spring_periods

    radius = config.grains.radius
    models, _, _ = scene_models(config)
    try:
        mass = config.material.grain_mass(radius)
        periods = spring_periods(models, config.material, radius, mass, config.grains.moment_of_inertia(mass))
    except (ValueError, ArithmeticError) as exc:
        raise marks.error(("grains", "radius"), f"the contact springs cannot be set up for this grain and material: {exc}") from None
    name = min(periods, key=periods.get)
    if not (math.isfinite(periods[name]) and periods[name] > 0):
        raise marks.error(("grains", "radius"), f"spring {name} has no finite period for this grain and material")
    return name, periods[name]


def _check_time_step(config, marks) -> None:
    from grainsim.timestep import time_unit

    run = config.run
    name, period = _stiffest(config, marks)
    key = "dt" if run.dt is not None else "dt_factor"
    dt = run.dt if run.dt is not None else run.dt_factor * period
    if dt >= STABLE_DT_FACTOR * period and not run.allow_unstable_dt:
        raise marks.error(
            ("run", key),
            f"a time step of {dt:.4g} s is at or above the stability limit T/pi = {STABLE_DT_FACTOR * period:.4g} s "
            f"of the stiffest spring ({name}, period T = {period:.4g} s): velocity Verlet blows up there. "
            "Choose a smaller value, or set run.allow_unstable_dt: true to run it anyway",
        )
    steps = run.max_time * time_unit(config.material, config.grains.radius) / dt
    if run.max_steps is None and not steps <= MAX_STEPS:
        raise marks.error(
            ("run", "max_time"),
            f"the run would take {steps:.3g} steps of {dt:.3g} s, more than {MAX_STEPS:.3g}; shorten it or cap run.max_steps",
        )


def _check_dimensions(config, marks) -> None:
    from grainsim.registry import registry
    from grainsim.scenes import scene_dimensions

    dimensions = scene_dimensions(config)
    if dimensions == 2:
        return
    reg = registry()
    if config.grains.inertia != "sphere":
        raise marks.error(("grains", "inertia"), f"{config.grains.inertia!r} is a 2D grain; a 3D scene has spheres")
    for name, params in config.contacts.models.items():
        model = reg.get("contact model", name)
        path = ("contacts", "models", name)
        if model.three_d is None:
            raise marks.error(path, f"contact model {name!r} has no 3D law (its laws are 2D only); "
                                    f"{config.scene}.dimensions: 3 needs models with one")
        problems = model.three_d.unsupported(params) if model.three_d.unsupported else []
        if problems:
            key, _, why = problems[0].partition(": ")
            raise marks.error(path + (key,), f"{why} (contact model {name!r} in a 3D scene)")
    for name in config.observers:
        if dimensions not in reg.get("observer", name).dimensions:
            raise marks.error(("observers", name), f"observer {name!r} works in 2D only so far; a 3D scene cannot "
                                                   "have it")


def _check_threads(config, marks) -> None:
    import numba

    threads, most = config.run.threads, numba.config.NUMBA_NUM_THREADS
    if threads != "auto" and threads > most:
        raise marks.error(
            ("run", "threads"),
            f"{threads} threads asked for, but numba runs at most {most} here (the cores, or NUMBA_NUM_THREADS); "
            "choose auto or a number up to that",
        )


def scene_grains(config, marks) -> int | None:
    """How many grains the config's scene will have, or None when a generator cannot say beforehand."""
    from grainsim.scenes import SCENES

    count = SCENES[config.scene].grains
    if count is None:
        return None
    try:
        return count(config)
    except FieldError as exc:
        raise _marked(marks, (config.scene,), exc) from None


def _check_memory(config, marks) -> None:
    n = scene_grains(config, marks)
    if n is None:
        return
    problem = too_large(n)
    if problem is not None:
        raise marks.error((config.scene,), f"the scene is too large to run here: {problem}")
