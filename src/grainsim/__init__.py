"""grainsim: 2D and 3D discrete-element simulation of collisions between dust aggregates.

Library use::

    import grainsim
    config = grainsim.load_config("configs/bcca_beta07.yaml", overrides=["collision.velocity=5"])
    result = grainsim.run(config, out="runs/v5")
    print(result.summary["outcome"])
"""

import pluggy

hookimpl = pluggy.HookimplMarker("grainsim")
"""Decorator for plugin hook implementations (see :mod:`grainsim.hookspecs`)."""

__version__ = "0.1.0"


def load_config(source, overrides=None):
    """Load and validate a config (a YAML path or a mapping); see :mod:`grainsim.config`."""
    from grainsim.config import load_config as _load

    return _load(source, overrides)


def run(config, out=None, progress=False, checkpoint_every=None, overwrite=False):
    """Run a config to its end (a :class:`grainsim.config.Config`, or what :func:`load_config`
    takes: a YAML path or a mapping); returns a :class:`grainsim.api.Result`."""
    from grainsim.api import run as _run

    return _run(config, out=out, progress=progress, checkpoint_every=checkpoint_every, overwrite=overwrite)


__all__ = ["hookimpl", "load_config", "run", "__version__"]
