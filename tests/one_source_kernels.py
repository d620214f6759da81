"""Kernels that use every construct of :mod:`antisway.export.one_source`'s subset, for
``test_one_source.py`` to run in Python, C and Structured Text."""
from math import sqrt


def mixed(n: int, x: list[float], w: list[float], idx: list[int], gain: float,
          flag: bool) -> float:
    """Every statement and operator of the subset."""
    total = 0.0
    count = 0
    for i in range(n):
        v = x[i] * gain
        if v > 1.0 and flag:
            total += v - 1.0
        elif v < -1.0 or not flag:
            total -= abs(v) / 3.0
        else:
            total *= 0.5
        w[i] = total + float(i)
        count += idx[i] * 2 - 1
    for i in range(1, n, 2):
        total += sqrt(abs(x[i])) * (-gain)
    for i in range(2, n):
        idx[i] = abs(idx[i - 1] - idx[i - 2])
        if idx[i] == 3:
            return total + float(count)
    return total - float(count)


def clip_all(n: int, lo: float, hi: float, v: list[float]) -> None:
    """Clip an array in place (no result)."""
    for i in range(n):
        if v[i] < lo:
            v[i] = lo
        if v[i] > hi:
            v[i] = hi
        if not (v[i] >= -1e300 and v[i] <= 1e300):
            v[i] = 0.0
            return


def _weighted_sum(n: int, x: list[float], w: float) -> float:
    """The first ``n`` of ``x`` summed, each times ``w`` (returns once, at its end)."""
    s = 0.0
    for i in range(n):
        s += x[i] * w
    return s


def _shift(n: int, v: list[float], delta: float) -> None:
    """The first ``n`` of ``v`` moved by ``delta`` (no result)."""
    for i in range(n):
        v[i] += delta


def calls(n: int, x: list[float], v: list[float], gain: float) -> float:
    """Calls to other kernels: assigned, as statements, in a loop, with bound arguments."""
    total = _weighted_sum(n, x, gain * 2.0)
    _shift(n, v, total)
    for i in range(n):
        s = _weighted_sum(i, x, 1.5)
        v[i] += s
    _shift(n, x, -gain)
    last = _weighted_sum(n, v, 1.0)
    return total - last


#: The element of a 16-bit table, as the one source reads it.
int16 = int


def truncated(n: int, q: list[int16], x: float, out: list[int]) -> int:
    """A 16-bit table read, and floats truncated toward zero (``int``)."""
    t = int(x)
    total = 0
    for i in range(n):
        total += q[i] * t
        out[i] = int(float(q[i]) / 3.0)
    return total + int(-x * 2.5)
