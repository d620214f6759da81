"""The generated C runtime controller, compiled and called from Python (ctypes).

:func:`build_c_controller` writes the shaper and controller sources of a crane file,
compiles antisway's own C with ``-std=c99 -Wall -Wextra -Werror -pedantic`` (and no
fused multiply-adds, so that it rounds as Python does) into a shared library, and returns a factory of :class:`CController`, whose ``step`` takes the
same :class:`~antisway.control.runtime.Inputs` as the Python controller.
"""
from __future__ import annotations

import ctypes
import shutil
import subprocess
from pathlib import Path

from ..control.runtime import Inputs, RuntimeDesign
from .c_runtime import export_control
from .c_shaper import export_c

__all__ = ["C_FLAGS", "CController", "build_c_controller", "compile_controller", "compiler",
           "load_library", "pack_inputs"]

#: Flags antisway's own generated C must compile under.
C_FLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", "-ffp-contract=off")

_SIZE = """#include "antisway_control.h"
unsigned long antisway_ctl_sizeof(void) { return (unsigned long)sizeof(antisway_ctl); }
"""


class _In(ctypes.Structure):
    _fields_ = [("trolley", ctypes.c_double), ("rope", ctypes.c_double),
                ("sway", ctypes.c_double), ("sway_age", ctypes.c_int), ("mode", ctypes.c_int),
                ("target", ctypes.c_double), ("speed", ctypes.c_double),
                ("hoist_mode", ctypes.c_int), ("hoist_target", ctypes.c_double),
                ("hoist_speed", ctypes.c_double), ("stop", ctypes.c_int),
                ("v_max", ctypes.c_double), ("a_max", ctypes.c_double)]


class _Out(ctypes.Structure):
    _fields_ = [("trolley_setpoint", ctypes.c_double), ("hoist_setpoint", ctypes.c_double),
                ("status", ctypes.c_long)]


def pack_inputs(inputs) -> bytes:
    """Inputs as an array of the C ``antisway_ctl_in`` structs, in this machine's layout
    (what a C harness reads back with ``fread``).

    Parameters
    ----------
    inputs : sequence of Inputs

    Returns
    -------
    bytes
        ``len(inputs) * sizeof(antisway_ctl_in)`` bytes.
    """
    arr = (_In * len(inputs))()
    for i, inp in enumerate(inputs):
        for name, _ in _In._fields_:
            setattr(arr[i], name, getattr(inp, name))
    return bytes(arr)


def compiler() -> str | None:
    """The C compiler on PATH.

    Returns
    -------
    str or None
        The path of cc or gcc, or None.
    """
    return shutil.which("cc") or shutil.which("gcc")


class CController:
    """One crane's C controller: ``step(Inputs) -> (trolley m/s, hoist m/s, status)``.

    Parameters
    ----------
    lib : ctypes.CDLL
        The compiled controller (:func:`build_c_controller`).
    trolley, rope : float
        The first encoder readings, m.
    """

    def __init__(self, lib, trolley: float, rope: float):
        self._lib = lib
        self._buf = ctypes.create_string_buffer(int(lib.antisway_ctl_sizeof()))
        if lib.antisway_ctl_init(self._buf, ctypes.c_double(trolley), ctypes.c_double(rope)) != 0:
            raise ValueError(f"the first readings must be finite (trolley {trolley!r} m, rope {rope!r} m)")
        self._in, self._out = _In(), _Out()

    def step(self, inp: Inputs):
        i = self._in
        for name, _ in _In._fields_:
            setattr(i, name, getattr(inp, name))
        self._lib.antisway_ctl_step(self._buf, ctypes.byref(i), ctypes.byref(self._out))
        return self._out.trolley_setpoint, self._out.hoist_setpoint, int(self._out.status)


def _compile(cmd):
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"the generated C does not compile:\n{res.stderr}")


def compile_controller(cc: str, out_dir, output, extra_sources=(), *, shared: bool = False,
                       flags=()) -> None:
    """Compile an export's controller (with ``extra_sources``, a harness or a shim) into
    ``output``: antisway's files, the MPC's among them, under :data:`C_FLAGS`.

    Parameters
    ----------
    cc : str
        The compiler.
    out_dir : str or Path
        The export (:func:`~antisway.export.c_shaper.export_c` and
        :func:`~antisway.export.c_runtime.export_control` written there).
    output : str or Path
        The program or shared library to write.
    extra_sources : sequence of path
        More of our own sources (held to :data:`C_FLAGS` too).
    shared : bool
        A shared library (position-independent code) instead of a program.
    flags : sequence of str
        More flags for our own files (a feature macro).

    Raises
    ------
    RuntimeError
        The code does not compile (the compiler's message).
    """
    out = Path(out_dir)
    pic = ["-fPIC"] if shared else []
    ours = [out / "antisway_shaper.c", out / "antisway_control.c", *map(Path, extra_sources)]
    # both axes (antisway.export.c_two_axes): the bridge's controller and the crane's step
    ours += [out / f for f in ("antisway_bridge_control.c", "antisway_crane.c") if (out / f).exists()]
    ours += [out / f for f in ("antisway_mpc.c", "antisway_bridge_mpc.c") if (out / f).exists()]
    _compile([cc, *C_FLAGS, *flags, *pic, *(["-shared"] if shared else []),
              "-o", str(output), *map(str, ours), "-lm"])


def load_library(out_dir, name: str, sizeof_source: str):
    """Compile an export (:func:`compile_controller`) with ``sizeof_source`` (the C that
    reports its struct's size) into ``lib<name>.so`` in ``out_dir`` and load it.

    Parameters
    ----------
    out_dir : Path
        The export.
    name : str
        The library's name.
    sizeof_source : str
        C source of the function that reports the controller struct's size (ctypes
        allocates it).

    Returns
    -------
    ctypes.CDLL

    Raises
    ------
    RuntimeError
        No C compiler, or the code does not compile (the compiler's message).
    """
    cc = compiler()
    if cc is None:
        raise RuntimeError("no C compiler (cc or gcc) on PATH")
    (out_dir / "sizeof.c").write_text(sizeof_source)
    lib = out_dir / f"lib{name}.so"
    compile_controller(cc, out_dir, lib, [out_dir / "sizeof.c"], shared=True)
    return ctypes.CDLL(str(lib))


def build_c_controller(cf, rd: RuntimeDesign, work_dir):
    """Generate, compile and load the C controller of ``cf`` with design ``rd``.

    Parameters
    ----------
    cf : CraneFile
    rd : RuntimeDesign
    work_dir : str or Path
        An existing directory for the sources and the library.

    Returns
    -------
    callable
        ``make(trolley, rope) -> CController``.

    Raises
    ------
    RuntimeError
        No C compiler, or the code does not compile (the compiler's message).
    """
    out = Path(work_dir)
    export_c(cf, out)
    export_control(rd, out, cf.crane.name or "a crane")
    handle = load_library(out, "antisway_control", _SIZE)
    handle.antisway_ctl_sizeof.restype = ctypes.c_ulong
    handle.antisway_ctl_init.restype = ctypes.c_int
    handle.antisway_ctl_init.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double]
    handle.antisway_ctl_step.restype = None
    handle.antisway_ctl_step.argtypes = [ctypes.c_void_p, ctypes.POINTER(_In), ctypes.POINTER(_Out)]
    return lambda trolley, rope: CController(handle, trolley, rope)
