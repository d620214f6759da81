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
