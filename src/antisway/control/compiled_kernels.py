"""The compiled path of the one-source kernels: the same function, the same arithmetic,
compiled by numba for the simulations.

A kernel of :mod:`antisway.control.mpc_kernels`, :mod:`antisway.control.observer_kernels`
or :mod:`antisway.control.runtime_kernels` is plain Python in the subset of
:mod:`antisway.export.one_source`; Python runs it as it reads (the reference) or through
:func:`compiled`. numba does not contract a product and a sum into one rounding, so the
compiled kernel gives the same bits as the plain one and as the exported C.
"""
from __future__ import annotations

import inspect
import types
from functools import lru_cache

__all__ = ["compiled"]


@lru_cache(maxsize=64)
def compiled(kernel):
    """``kernel`` compiled by numba, with the kernels it calls compiled too
    (numba binds a global function when it compiles, so a callee must be a compiled one).

    Parameters
    ----------
    kernel : function
        A module-level one-source kernel.

    Returns
    -------
    numba dispatcher
        Called as the kernel is; its arrays are float64 or int64 ndarrays.
    """
    import numba  # numba: the kernels' compiled path

    module = kernel.__globals__
    # a kernel calls nothing but kernels (its module's, or those it imports)
    callees = {name: compiled(module[name]) for name in kernel.__code__.co_names
               if inspect.isfunction(module.get(name))}
    if callees:
        kernel = types.FunctionType(kernel.__code__, {**module, **callees}, kernel.__name__,
                                    kernel.__defaults__, kernel.__closure__)
    return numba.njit(cache=True)(kernel)
