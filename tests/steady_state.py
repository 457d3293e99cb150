"""What the 2D steady pass may write into the contact state: each handled contact's new steady
slot (its model's ``steady_slot``), with the value it left in ``csteady``; nothing else."""


from grainsim.kernel.template import HANDLED, S_VALUE


def steady_written(sim, cstate, csteady, start, stop):
    """``cstate`` as the steady pass over contacts start..stop-1 should leave it."""
    out = cstate.copy()
    for k in range(start, stop):
        model = sim.models[sim.state.cmodel[k]]
        if model.steady_slot is not None and csteady[HANDLED, k - start] != 0.0:
            out[model.slots.index(model.steady_slot), k] = csteady[S_VALUE, k - start]
    return out
