"""Arrays numba counts no references of, for the kernels' hot loops.

numba counts references to every array: a view of one (a row, a field of a packed model)
and every call passing one (inlined helpers included) increments and decrements its
owner's count, through NRT_incref / NRT_decref, atomic calls LLVM cannot remove. In the
sphere kernel's loops they made about half of its time (perf, the recorded Panda planning
calls). A kernel passes the arrays its loops use through `borrowed` once, and its loops
then count nothing.
"""

from __future__ import annotations

from zenplan.jit import intrinsic


@intrinsic
def borrowed(typingctx, arrays):
    """The tuple of arrays `arrays` as views numba counts no references of (their memory's
    owner dropped: null), so that no view of one, nor a call passing one, counts.

    Only for arrays something else keeps alive while the views are used: a kernel's
    arguments (its caller holds them) and arrays the kernel keeps itself, its last use of
    them (`keep_alive`) after its last use of their views. Never returned to Python: an
    array with no owner there would outlive its memory."""
    from numba import types
    from numba.core import cgutils
    from numba.np.arrayobj import make_array

    if not (isinstance(arrays, types.BaseTuple)
            and all(isinstance(t, types.Array) for t in arrays.types)):
        return None

    def codegen(context, builder, signature, args):
        out = []
        for i, array_type in enumerate(signature.args[0].types):
            view = make_array(array_type)(context, builder, builder.extract_value(args[0], i))
            view.meminfo = cgutils.get_null_value(view.meminfo.type)
            view.parent = cgutils.get_null_value(view.parent.type)
            out.append(view._getvalue())
        return context.make_tuple(builder, signature.return_type, out)

    return arrays(arrays), codegen


@intrinsic
def keep_alive(typingctx, arrays):
    """A use of `arrays` that compiles to nothing: numba releases an array after its last
    use, so this call, after the last use of their `borrowed` views, keeps them alive."""
    from numba import types

    def codegen(context, builder, signature, args):
        return context.get_dummy_value()

    return types.none(arrays), codegen
