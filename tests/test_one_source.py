"""The one source of the drive's arithmetic: kernels in the Python subset, printed as C and
Structured Text, run in all three with the same results to the last bit; what is outside
the subset refused with its line."""
import ctypes
import importlib.util
import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import one_source_kernels as kernels
from antisway.control.mpc_kernels import mpc_rate
from antisway.control.mpc_solver import ADMM, admm_tables, rate_of
from antisway.export.compiled import C_FLAGS, compiler
from antisway.export.one_source import SubsetError, read, to_c, to_st
from antisway.export.st_model import st_text
from gantry import cf, needs_cc  # noqa: F401 (fixture)
from st_eval import Frame, Program

SIZE = 9
C_TYPES = {"float": ctypes.c_double, "int": ctypes.c_int, "bool": ctypes.c_int,
           "int16": ctypes.c_short}
NUMPY_TYPES = {"list[float]": np.float64, "list[int]": np.intc, "list[int16]": np.int16}


@pytest.fixture(scope="module")
def c_library(tmp_path_factory):
    """The kernels and the MPC's solver as C, compiled under antisway's flags."""
    folder = tmp_path_factory.mktemp("one_source")
    src = folder / "kernels.c"
    src.write_text("#include <math.h>\n#include <stdlib.h>\n\n" + "\n".join(
        to_c(read(fn), prefix="") for fn in (kernels.mixed, kernels.clip_all, kernels.calls,
                                              kernels.truncated, mpc_rate)))
    lib = folder / "libkernels.so"
    subprocess.run([compiler(), *C_FLAGS, "-fPIC", "-shared", "-o", str(lib), str(src), "-lm"],
                   check=True, capture_output=True)
    return ctypes.CDLL(str(lib))


def _c_call(lib, fn, args):
    """Call a kernel's C with Python values (arrays as numpy, written back)."""
    k = read(fn)
    cfn = getattr(lib, k.name)
    cfn.restype = C_TYPES[k.returns] if k.returns else None
    out, keep = [], []
    for (name, kind), v in zip(k.params, args):
        if kind.startswith("list"):
            arr = np.ascontiguousarray(v, NUMPY_TYPES[kind])
            keep.append((arr, v))
            out.append(arr.ctypes.data_as(ctypes.POINTER(C_TYPES[kind[5:-1]])))
        else:
            out.append(C_TYPES[kind](v))
    result = cfn(*out)
    for arr, v in keep:
        v[:] = arr
    return bool(result) if k.returns == "bool" else result


def _st_call(fn, sizes, args):
    """Call a kernel's ST, printed and run by the evaluator (arrays written back)."""
    k = read(fn)
    prog = Program(st_text(to_st(k, sizes)))
    pou = prog.pous[k.name.upper()]
    frame = Frame(prog, pou)
    for (name, kind), v in zip(k.params, args):
        if kind.startswith("list"):
            frame.vars[name.upper()].data[:] = [float(x) if kind == "list[float]" else int(x) for x in v]
        else:
            frame.store(name.upper(), v)
    frame.run(pou.body)
    for (name, kind), v in zip(k.params, args):
        if kind.startswith("list"):
            v[:] = frame.vars[name.upper()].data
    return None if k.returns is None else frame.vars[k.name.upper()]


def _three(lib, fn, sizes, args):
    """The kernel's result and its arrays after the call, in Python, C and ST."""
    runs = []
    for how in ("python", "c", "st"):
        mine = [np.array(a, copy=True) if isinstance(a, np.ndarray) else a for a in args]
        if how == "python":
            result = fn(*mine)
        elif how == "c":
            result = _c_call(lib, fn, mine)
        else:
            result = _st_call(fn, sizes, mine)
        runs.append((result, [a for a in mine if isinstance(a, np.ndarray)]))
    return runs


def _same(a, b) -> bool:
    if isinstance(a, float) or isinstance(b, float):
        return (math.isnan(a) and math.isnan(b)) or (a == b and math.copysign(1, a) == math.copysign(1, b))
    return a == b


finite = st.floats(-50.0, 50.0, allow_nan=False, allow_subnormal=False)


@needs_cc
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(x=st.lists(finite, min_size=SIZE, max_size=SIZE),
       idx=st.lists(st.integers(-5, 5), min_size=SIZE, max_size=SIZE),
       gain=finite, flag=st.booleans(), n=st.integers(0, SIZE))
def test_python_c_and_st_run_one_kernel_alike(c_library, x, idx, gain, flag, n):
    args = [n, np.array(x), np.zeros(SIZE), np.array(idx), gain, flag]
    sizes = {"x": SIZE, "w": SIZE, "idx": SIZE}
    (py, py_arrays), *others = _three(c_library, kernels.mixed, sizes, args)
    for result, arrays in others:
        assert _same(result, py)
        for a, b in zip(arrays, py_arrays):
            assert all(_same(float(u), float(v)) for u, v in zip(a, b))


@needs_cc
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(q=st.lists(st.integers(-32768, 32767), min_size=SIZE, max_size=SIZE),
       x=st.floats(-1000.0, 1000.0, allow_nan=False), n=st.integers(0, SIZE))
def test_a_16_bit_table_and_truncation_toward_zero_run_alike(c_library, q, x, n):
    """Written out: ``int`` truncates toward zero (C's cast, ST's ``TRUNC``), and a
    16-bit table's elements are read as ints (C ``short``, ST ``INT``)."""
    args = [n, np.array(q, np.int64), x, np.zeros(SIZE, np.int64)]  # C gets short and int
    runs = _three(c_library, kernels.truncated, {"q": SIZE, "out": SIZE}, args)
    t = math.trunc(x)
    want = sum(v * t for v in q[:n]) + math.trunc(-x * 2.5)
    want_out = [math.trunc(v / 3.0) for v in q[:n]] + [0] * (SIZE - n)
    for result, arrays in runs:
        assert result == want
        assert [int(v) for v in arrays[1]] == want_out
    assert "const short *q" in to_c(read(kernels.truncated))
    assert "TRUNC(" in st_text(to_st(read(kernels.truncated), {"q": SIZE, "out": SIZE}))


@needs_cc
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(v=st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=SIZE, max_size=SIZE),
       lo=finite, width=st.floats(0.0, 10.0))
def test_a_kernel_without_a_result_and_an_early_return(c_library, v, lo, width):
    args = [SIZE, lo, lo + width, np.array(v)]
    runs = _three(c_library, kernels.clip_all, {"v": SIZE}, args)
    py = runs[0][1][0]
    for _, (arr,) in runs[1:]:
        assert all(_same(float(a), float(b)) for a, b in zip(arr, py))


@needs_cc
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(x=st.lists(finite, min_size=SIZE, max_size=SIZE),
       v=st.lists(finite, min_size=SIZE, max_size=SIZE), gain=finite, n=st.integers(0, SIZE))
def test_a_kernel_calling_kernels_runs_alike_written_out_in_c_and_st(c_library, x, v, gain, n):
    # Python runs the calls; the C and the ST have each callee written out in the caller
    args = [n, np.array(x), np.array(v), gain]
    (py, py_arrays), *others = _three(c_library, kernels.calls, {"x": SIZE, "v": SIZE}, args)
    for result, arrays in others:
        assert _same(result, py)
        for a, b in zip(arrays, py_arrays):
            assert all(_same(float(u), float(w)) for u, w in zip(a, b))


def test_a_called_kernel_is_written_out_with_its_own_names():
    k = read(kernels.calls)
    text = to_c(k)
    assert "_weighted_sum" not in text and "_shift" not in text  # no call is left
    # each call site has its own locals; a name or a constant argument is used as it is
    assert {"k1_s", "k3_s", "k5_s", "k1_w", "k4_delta"} <= set(dict(k.local_types))
    assert "(x[k3_i] * 1.5)" in text and "x" in k.written


@needs_cc
def test_the_mpcs_solver_is_one_arithmetic_in_python_c_and_st(cf, c_library):
    from antisway.control.from_file import runtime_design_of

    d = runtime_design_of(cf, law="mpc").design
    t = admm_tables(d)
    err = np.array([0.02, -0.01, 0.05, -0.03, 0.1, 0.0, 0.0])[:d.n_states]
    s = t.scratch()
    args = [4, err, 0.3, 1.0, 0.4, 0.05, t.points, t.m, t.n, t.c, ADMM["iterations"],
            ADMM["sigma"], ADMM["alpha"], ADMM["residual"], t.M, t.G, t.rho, s["q"], s["rhs"],
            s["x"], s["xt"], s["z"], s["y"], np.zeros(1, int)]
    sizes = {"err": t.m, "minv": t.M.size, "gmap": t.G.size, "rho": t.points, "q": t.n,
             "rhs": t.n, "x": t.n, "xt": t.n, "z": 2 * t.n, "y": 2 * t.n, "fallback": 1}
    py = mpc_rate(*[np.array(a, copy=True) if isinstance(a, np.ndarray) else a for a in args])
    c = _c_call(c_library, mpc_rate, [np.array(a, copy=True) if isinstance(a, np.ndarray) else a
                                       for a in args])
    st_result = _st_call(mpc_rate, sizes, [np.array(a, copy=True) if isinstance(a, np.ndarray) else a
                                           for a in args])
    compiled, fallback = rate_of(t, 4, err, 0.3, 1.0, 0.4, 0.05, t.scratch())
    assert not fallback and 0 < abs(py) <= 0.4
    assert py == c == st_result == compiled


OUTSIDE = [
    ("def f(x: float) -> float:\n    return x ** 2\n", "Pow is outside"),
    ("def f(x: float) -> float:\n    y = 0\n    y = x\n    return y\n", "y is int, not float"),
    ("def f(x: float, i: int) -> float:\n    return x * i\n", "both operands"),
    ("def f(i: int) -> float:\n    return i / 2\n", "between floats"),
    ("def f(x: float) -> float:\n    x = 1.0\n    return x\n", "parameter x is not assigned"),
    ("def f(n: int, v: list[float]) -> None:\n    i = 0\n    while i < n:\n        i += 1\n", "While"),
    ("def f(n: int) -> int:\n    t = 0\n    for i in range(0, n, -1):\n        t += i\n    return t\n", "positive integer"),
    ("def f(n: int) -> int:\n    t = 0\n    for i in range(n):\n        i = 2\n    return t\n", "assigned in its loop"),
    ("def f(x: float) -> float:\n    return min(x, 1.0)\n", "a call is"),
    ("def f(x: float, X: float) -> float:\n    return x + X\n", "differ only in case"),
    ("def f(x: float) -> float:\n    by = x\n    return by\n", "reserved word"),
    ("def f(v: list[float]) -> float:\n    return v\n", "used whole"),
    ("def f(x: float) -> int:\n    return x\n", "the result is int"),
    ("def f(x: float) -> float:\n    return 1.0 if x > 0.0 else 0.0\n", "IfExp"),
    ("def f(x: float) -> float:\n    return y\n", "y is used before"),
    ("def f(x):\n    return x\n", "needs a type"),
    ("def g(x: float) -> float:\n    if x > 0.0:\n        return x\n    return 0.0\n\n\n"
     "def f(x: float) -> float:\n    y = g(x)\n    return y\n", "returns once, at its end"),
    ("def g(v: list[float]) -> None:\n    v[0] = 1.0\n    return\n\n\n"
     "def f(v: list[float]) -> None:\n    g(v)\n", "so it has no return"),
    ("def g(v: list[float]) -> None:\n    v[0] = 1.0\n\n\n"
     "def f(v: list[float]) -> None:\n    g(v[0])\n", "passed by name"),
    ("def f(x: float) -> float:\n    y = min(x, 1.0)\n    return y\n", "not a kernel this module defines or imports"),
    ("int16 = int\n\n\ndef f(v: list[int16]) -> None:\n    v[0] = 1\n", "16-bit table, only read"),
    ("def f(i: int) -> int:\n    return int(i)\n", "int\\(int\\) is outside"),
]


@pytest.mark.parametrize("source, words", OUTSIDE)
def test_what_is_outside_the_subset_is_refused_with_its_line(tmp_path, source, words):
    path = tmp_path / f"planted_{abs(hash(source))}.py"
    path.write_text("from math import sqrt\n\n\n" + source)
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[path.stem] = module
    spec.loader.exec_module(module)
    with pytest.raises(SubsetError, match=words) as e:
        read(module.f)
    assert "line" in str(e.value) or "needs a type" in str(e.value)


def test_the_shipped_kernels_are_inside_the_subset():
    for fn in (mpc_rate, kernels.mixed, kernels.clip_all, kernels.calls, kernels.truncated):
        k = read(fn)
        assert k.name == fn.__name__ and k.body
