"""Both axes' generated C controller (:mod:`antisway.export.c_two_axes`), compiled and called
from Python (ctypes): :class:`CTwoAxisController` takes the same
:class:`~antisway.control.two_axes.TwoAxisInputs` as the Python class, so that the
spatial chain's closed loop (:func:`~antisway.control.two_axes_simulation.run_two_axes`) runs
either."""
from __future__ import annotations

import ctypes
from pathlib import Path

from ..control.two_axes import TwoAxisDesign, TwoAxisInputs
from .c_shaper import export_c
from .c_two_axes import export_two_axes
from .compiled import load_library

__all__ = ["CTwoAxisController", "build_c_two_axes"]

_SIZE = """#include "antisway_crane.h"
unsigned long antisway_crane_sizeof(void) { return (unsigned long)sizeof(antisway_crane); }
"""


class _In(ctypes.Structure):
    _fields_ = [("trolley", ctypes.c_double), ("bridge", ctypes.c_double),
                ("rope", ctypes.c_double), ("sway_x", ctypes.c_double),
                ("sway_y", ctypes.c_double), ("sway_age", ctypes.c_int), ("mode", ctypes.c_int),
                ("target_x", ctypes.c_double), ("target_y", ctypes.c_double),
                ("speed_x", ctypes.c_double), ("speed_y", ctypes.c_double),
                ("hoist_mode", ctypes.c_int), ("hoist_target", ctypes.c_double),
                ("hoist_speed", ctypes.c_double), ("stop", ctypes.c_int)]


class _Out(ctypes.Structure):
    _fields_ = [("trolley_setpoint", ctypes.c_double), ("bridge_setpoint", ctypes.c_double),
                ("hoist_setpoint", ctypes.c_double), ("status_x", ctypes.c_long),
                ("status_y", ctypes.c_long)]


class CTwoAxisController:
    """The C controller of both axes: ``step(TwoAxisInputs) -> (trolley m/s, bridge m/s,
    hoist m/s, status x, status y)``, as :meth:`~antisway.control.two_axes.TwoAxisController.step`.

    Parameters
    ----------
    lib : ctypes.CDLL
        The compiled controller (:func:`build_c_two_axes`).
    trolley, bridge, rope : float
        The first encoder readings, m.
    """

    def __init__(self, lib, trolley: float, bridge: float, rope: float):
        self._lib = lib
        self._buf = ctypes.create_string_buffer(int(lib.antisway_crane_sizeof()))
        if lib.antisway_crane_init(self._buf, trolley, bridge, rope) != 0:
            raise ValueError(f"the first readings must be finite (trolley {trolley!r} m, bridge "
                             f"{bridge!r} m, rope {rope!r} m)")
        self._in, self._out = _In(), _Out()

    def step(self, inp: TwoAxisInputs):
        i, o = self._in, self._out
        for name, _ in _In._fields_:
            setattr(i, name, getattr(inp, name))
        self._lib.antisway_crane_step(self._buf, ctypes.byref(i), ctypes.byref(o))
        return o.trolley_setpoint, o.bridge_setpoint, o.hoist_setpoint, int(o.status_x), int(o.status_y)


def build_c_two_axes(cf, design: TwoAxisDesign, work_dir):
    """Generate, compile and load both axes' C controller of ``cf``.

    Parameters
    ----------
    cf : CraneFile
    design : TwoAxisDesign
    work_dir : str or Path
        An existing directory for the sources and the library.

    Returns
    -------
    callable
        ``make(trolley, bridge, rope) -> CTwoAxisController``.

    Raises
    ------
    RuntimeError
        No C compiler, or the code does not compile (the compiler's message).
    """
    out = Path(work_dir)
    export_c(cf, out)
    export_two_axes(design, out, cf.crane.name or "a crane")
    lib = load_library(out, "antisway_crane", _SIZE)
    lib.antisway_crane_sizeof.restype = ctypes.c_ulong
    lib.antisway_crane_init.restype = ctypes.c_int
    lib.antisway_crane_init.argtypes = [ctypes.c_void_p] + [ctypes.c_double] * 3
    lib.antisway_crane_step.restype = None
    lib.antisway_crane_step.argtypes = [ctypes.c_void_p, ctypes.POINTER(_In), ctypes.POINTER(_Out)]
    return lambda trolley, bridge, rope: CTwoAxisController(lib, trolley, bridge, rope)
