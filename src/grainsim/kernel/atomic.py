"""An atomic counter for the multi-threaded kernel's lanes (grainsim.kernel.template.steady_lanes)."""

from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


@intrinsic
def take_next(typingctx, array, index):
    """Add 1 to the int64 ``array[index]`` atomically; returns the value before (LLVM's
    ``atomicrmw add``): each thread that asks gets a different number."""
    if not (isinstance(array, types.Array) and array.dtype == types.int64 and isinstance(index, types.Integer)):
        return None

    def codegen(context, builder, signature, args):
        aryty = signature.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        at = context.cast(builder, args[1], signature.args[1], types.intp)
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [at])
        return builder.atomic_rmw("add", ptr, context.get_constant(types.int64, 1), "seq_cst")

    return types.int64(array, index), codegen
