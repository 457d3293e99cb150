"""The processor's cycle counter, for kernels generated with ``profile=True``.

:func:`grainsim.kernel.codegen.load_kernel` with ``profile=True`` fills the
template's ``tick`` with a read of this counter, so that ``State.clock``
accumulates the cycles of each phase of every step of a whole run; an
ordinary kernel's ``tick`` is empty and compiles to nothing.
"""

from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic

from grainsim.jit import jit

PHASES = ("grains", "neighbours", "formation", "owners", "steady_laws", "sums", "deferred", "full_law", "outside")
"""The phases a profiling kernel times, in the order of ``State.clock``: the grain
passes; neighbour-list builds; the formation pass; in the multi-threaded kernel, the
serial pass that finds each grain's lowest contact row (its owner) and zeroes the
forces; the contacts' geometry and steady laws (in the multi-threaded kernel with their
sums, one parallel region); their sums onto the grains (serial kernel); the serial pass
over the contacts the lanes deferred (multi-threaded kernel); the full law for the
contacts the steady pass left; the time between chunks."""

COUNTS = ("steps", "contact_steps", "rebuilds", "steady_cuts", "full_law_contacts", "listed", "deferred_additions")
"""What a profiling kernel counts, after the phases in ``State.clock``: steps;
contacts summed over steps; neighbour-list builds; spring cuts made by the
steady pass; contacts given to the full law; in the multi-threaded kernel, the
contacts its lanes listed for the serial pass (deferred, cut or left) and the
deferred additions onto a grain that pass made."""

(P_GRAINS, P_NEIGHBOURS, P_FORMATION, P_OWNERS, P_STEADY, P_SUMS, P_DEFERRED, P_FULL_LAW,
 P_OUTSIDE) = range(len(PHASES))
C_STEPS, C_CONTACT_STEPS, C_REBUILDS, C_STEADY_CUTS, C_FULL_LAW, C_LISTED, C_DEFERRED = range(
    len(PHASES), len(PHASES) + len(COUNTS))

LANE_CLOCKS = 8
"""Lanes of the multi-threaded contact pass whose busy cycles a profiling kernel books, each
in a slot of its own from ``State.clock[LANE_BUSY]`` (a lane beyond them is not timed):
against the pass's phase, they show the lanes' balance and what entering the region costs."""
LANE_BUSY = len(PHASES) + len(COUNTS)

LAST = LANE_BUSY + LANE_CLOCKS
"""``State.clock[LAST]`` holds the counter at the previous tick."""


@intrinsic
def cycles(typingctx):
    """LLVM's ``readcyclecounter``: the time-stamp counter on x86 (constant rate)."""

    def codegen(context, builder, signature, args):
        counter = builder.module.declare_intrinsic("llvm.readcyclecounter", fnty=ir.FunctionType(ir.IntType(64), []))
        # Fences: the compiler may not move a phase's loads and stores across a tick.
        builder.fence("seq_cst")
        now = builder.call(counter, [])
        builder.fence("seq_cst")
        return now

    return types.int64(), codegen


@jit
def restart(clock):
    """Zero the phase clocks; the next tick counts from now."""
    clock[:] = 0
    clock[LAST] = cycles()
