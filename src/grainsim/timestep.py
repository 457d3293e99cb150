"""The time step from the stiffest spring in the scene, and the time unit."""

from __future__ import annotations

import math


TIME_UNIT = "T_n"
"""Name of the time unit of every time a user reads or writes (configs, summaries,
snapshots, trajectories, sweep stores): the source's unit, see :func:`time_unit`."""


def time_unit(material, radius: float) -> float:
    """T_n = 2 pi sqrt((m/2) / k_n), the period of the normal (stretching) vibration of a
    non-sintered (JKR) contact between two equal grains at equilibrium, k_n = 6 F_c / (5 delta_0):
    1.22e-9 s for 0.1 um ice. The source normalises time "with the vibration period of
    stretching motion for a non-sintered contact" (SPEC section 6); Wada et al.'s
    t_c = sqrt((m/2) delta_c / F_c) (:func:`wada_time`) is 2 pi sqrt(5 delta_0 / (6 delta_c))
    = 6.31 times shorter."""
    rstar, delta_0, _, f_c = _jkr_scales(material, radius)
    k_n = 6.0 * f_c / (5.0 * delta_0)
    return 2.0 * math.pi * math.sqrt(0.5 * material.grain_mass(radius) / k_n)


def wada_time(material, radius: float) -> float:
    """t_c = sqrt((m/2) delta_c / F_c) of Wada et al. (2007) for two equal grains:
    1.935e-10 s for 0.1 um ice (their 0.95 R^(7/6) rho^(1/2) gamma^(-1/6) E*^(-1/3)
    rounds the prefactor, giving 1.94e-10). Not a unit of grainsim's inputs or outputs."""
    _, _, delta_c, f_c = _jkr_scales(material, radius)
    return math.sqrt(0.5 * material.grain_mass(radius) * delta_c / f_c)


def _jkr_scales(material, radius: float) -> tuple[float, float, float, float]:
    """(R*, delta_0, delta_c, F_c) of a JKR contact between two equal grains (SPEC section 2)."""
    rstar = radius / 2.0
    a0 = (9.0 * math.pi * material.gamma * rstar**2 / material.E_star) ** (1.0 / 3.0)
    delta_0 = a0**2 / (3.0 * rstar)
    delta_c = a0**2 / (2.0 * 6.0 ** (1.0 / 3.0) * rstar)
    f_c = 3.0 * math.pi * material.gamma * rstar
    return rstar, delta_0, delta_c, f_c


def spring_periods(models, material, radius: float, mass: float, inertia: float) -> dict[str, float]:
    """Every spring period of every model in play (s), for grains of ``radius``, ``mass`` and
    moment of inertia ``inertia`` (kg m^2)."""
    periods: dict[str, float] = {}
    for model, params in models:
        periods.update(model.periods(params, material, radius, mass, inertia))
    return periods


def choose_time_step(
    models, material, radius: float, mass: float, inertia: float, factor: float
) -> tuple[float, str, float]:
    """(dt, name of the spring that set it, its period): dt = factor x the shortest period."""
    periods = spring_periods(models, material, radius, mass, inertia)
    name = min(periods, key=periods.get)
    return factor * periods[name], name, periods[name]


def steps_to_max_time(config, dt: float, unit: float) -> int:
    """Steps from t = 0 to ``run.max_time`` (in units of ``unit`` seconds), whatever ``run.max_steps`` says."""
    return math.ceil(config.run.max_time * unit / dt)


def max_steps(config, dt: float, unit: float) -> int:
    """Steps to max_time, capped by max_steps."""
    steps = steps_to_max_time(config, dt, unit)
    return min(steps, config.run.max_steps) if config.run.max_steps is not None else steps
