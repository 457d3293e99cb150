"""Built-in observers, registered through the ``grainsim`` entry points like any plugin."""

from __future__ import annotations

from grainsim import hookimpl
from grainsim.observers import NoParams, ObserverSpec
from grainsim.observers.energy import EnergyObserver, EnergyParams
from grainsim.observers.fragments import FragmentObserver, OutcomeObserver, OutcomeParams
from grainsim.observers.necks import ContactCountObserver, NeckObserver
from grainsim.observers.pictures import SnapshotObserver, SnapshotParams, TrajectoryObserver, TrajectoryParams


@hookimpl
def grainsim_observers():
    """The observers shipped with grainsim."""
    return [
        ObserverSpec("energy", EnergyParams, EnergyObserver, "energy partition by channel; energy.csv time series",
                     dimensions=(2, 3)),
        ObserverSpec("fragments", NoParams, FragmentObserver, "sticking efficiency, Rg, fragment mass fraction",
                     dimensions=(2, 3)),
        ObserverSpec("outcome", OutcomeParams, OutcomeObserver, "sticking/bouncing/fragmentation; stops a settled run",
                     dimensions=(2, 3)),
        ObserverSpec("necks", NoParams, NeckObserver, "broken sintered necks by mode; E_k/E_sint", dimensions=(2, 3)),
        ObserverSpec("contacts", NoParams, ContactCountObserver, "contacts per grain; E_k/E_roll", dimensions=(2, 3)),
        ObserverSpec("snapshots", SnapshotParams, SnapshotObserver, "PNG panels of the state over time",
                     dimensions=(2, 3)),
        ObserverSpec("trajectory", TrajectoryParams, TrajectoryObserver, "extended XYZ trajectory for OVITO",
                     dimensions=(2, 3)),
    ]
