"""Observers: read the state between jitted chunks and add keys to the summary.

An observer runs only if the config names it (``observers: {energy: {interval: 10}}``),
so what no observer asks for is never computed. Its trigger is an ``interval``
in the run's time unit T_n (turned into ``every`` steps at the start: the chunk
ends exactly at each multiple) and the end of the run.
"""

from __future__ import annotations

from typing import Callable

import attrs


@attrs.frozen
class ObserverSpec:
    """Registration record of an observer."""

    name: str
    params: type
    """attrs class of its parameters (all with defaults)."""
    factory: Callable
    """``factory(params, context) -> Observer``."""
    doc: str = ""


class Observer:
    """Base class of observers: override what you need.

    The run calls ``start`` once, ``next_due(step)`` to learn the next step the observer wants
    to see (chunks end there), ``observe`` at that step, ``should_stop`` after
    every chunk, and ``finish`` once at the end for its summary keys.
    """

    name = "observer"
    every: int | None = None

    def __init__(self, params, context):
        self.params = params

    @staticmethod
    def steps_of(interval: float, sim, context) -> int:
        """The whole number of steps (at least 1) nearest to ``interval`` T_n."""
        return max(1, round(interval * context.time_unit / sim.dt))

    def next_due(self, step: int) -> int | None:
        """The first step after ``step`` at which to observe (default: multiples of ``every``)."""
        return None if not self.every else (step // self.every + 1) * self.every

    def start(self, sim, context) -> None:
        """Called once, before the first step."""

    def observe(self, sim, context) -> None:
        """Look at the state (between chunks)."""

    def should_stop(self, sim, context) -> bool:
        """Whether the run can end now."""
        return False

    def finish(self, sim, context) -> dict:
        """Summary keys at the end of the run."""
        return {}


@attrs.frozen
class NoParams:
    """Parameters of an observer that has none."""


@attrs.define
class RunContext:
    """What observers may need to know about the run besides the simulation."""

    config: object
    out: object
    time_unit: float
    initial_kinetic: float = 0.0
    extra: dict = attrs.field(factory=dict)
